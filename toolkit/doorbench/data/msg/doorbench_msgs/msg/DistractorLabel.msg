# A door-like object in view (Posada §4: pillars, cabinets, frames; people in front of doors).
string id
string cls                      # pillar | cabinet | shelf | picture | poster | window | person
float64[2] bearing              # bearing span [from, to], counter-clockwise, radians
float64 distance                # metres
