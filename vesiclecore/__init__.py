"""Phase-field solver for 3D vesicle dynamics (Biben, Kassner & Misbah, PRE 71, 041921, 2005)."""
