# Lee et al., "Door detection algorithm of mobile robot in hallway using PC-camera", §4.2,
# Tables 2-6: p(X_door | feature value). Every table's wall row is 1 - door row, as printed.
# A user file with these keys replaces them (doorbench bayes --tables FILE, or bayes.tables in
# a parameter file); keys it does not give keep the values below.

# Table 2 (DW, width of the area, x in mm): p(door | x) = exp(-1/2 ((x - mean)/sd)^2) / divisor.
# Peak and spread from the "Korea Standard door width" (doors of 790 or 890 mm, §2).
width_mean_mm: 840.0
width_sd_mm: 127.4
width_divisor: 1.8

# Table 3 (DF, number of door-frame areas beside the area).
frames_2: 0.6
frames_1: 0.5
frames_0: 0.4

# Table 4 (D, difference of depth). Its title is missing in the text; the title printed as
# "Table 5: The difference of depth" belongs to this table. Sign: "-" = deeper than the wall.
depth_minus: 0.91
depth_zero: 0.04
depth_plus: 0.5

# Table 5 (DK, door knob), printed under the wrong title "The difference of depth".
knob_exist: 0.6
knob_not_exist: 0.03

# Table 6 (OC, state of door: open/close change against the previous record).
oc_change: 0.94
oc_no_change: 0.5
