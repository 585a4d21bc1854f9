# A door-like object in view (Posada §4: pillars, cabinets, frames; people in front of doors),
# or a confuser of real buildings: an object (furniture, rug, sign, handrail, equipment) or a
# line of the building itself (wall-ceiling edge in the lintel band, room corner, glass mullion,
# floorboard seams imaged near radial).
string id
string cls                      # pillar | cabinet | shelf | picture | poster | window | person
                                # | furniture | rug | sign | handrail | equipment
                                # | wall-ceiling | room-corner | glass-mullion | floorboard
float64[2] bearing              # bearing span [from, to], counter-clockwise, radians
float64 distance                # metres
