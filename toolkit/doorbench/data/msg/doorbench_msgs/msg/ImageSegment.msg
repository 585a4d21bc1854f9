# A straight segment in image pixels: (u0, v0) -> (u1, v1).
# For a door post, (u0, v0) is the top end (lintel height) and (u1, v1) the bottom end.
float64 u0
float64 v0
float64 u1
float64 v1
