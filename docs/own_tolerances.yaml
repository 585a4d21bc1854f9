# doorbench's own tolerances: the thresholds the papers use without giving a value (corner
# tolerances, minimal post and segment lengths, merging and double-line geometry, door
# overlap), for `doorbench tune REC --space docs/own_tolerances.yaml --method optuna`.
detector.patterns.corner_distance: {uniform: [0.02, 0.10]}
detector.patterns.corner_gap: {uniform: [0.02, 0.15]}
detector.patterns.min_post_length: {uniform: [0.04, 0.12]}
detector.patterns.max_overlap: {uniform: [0.2, 0.9]}
detector.lines.min_length: {uniform: [3.0, 10.0]}
detector.lines.merge_gap_ratio: {uniform: [0.1, 1.0]}
detector.lines.merge_offset: {uniform: [1.0, 4.0]}
detector.lines.double_angle_deg: {uniform: [3.0, 15.0]}
detector.lines.double_length_ratio: {uniform: [0.3, 0.8]}
