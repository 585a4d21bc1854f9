# A point in a 2-D image, pixels (origin: top-left corner of the top-left pixel).
float64 x
float64 y
