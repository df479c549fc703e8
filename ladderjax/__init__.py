"""ladderjax: can this humanoid climb this ladder, and which hardware change would let it?"""
