"""Batched feasibility of a configuration at a stance (contacts, limits, collisions, statics)."""
