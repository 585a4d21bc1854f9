# An example search space for `doorbench tune --space docs/space.yaml`: dotted parameter
# names (as in reports/*/params.yaml) to domains. Line and pattern parameters only, so the
# edge maps and linked contours of every frame are computed once and shared.
detector.lines.split_tolerance: {grid: [1.5, 2.0, 3.0, 4.0]}
detector.lines.horizontal_min_deg: {grid: [35.0, 40.0, 45.0]}
detector.lines.vertical_max_deg: {grid: [10.0, 15.0]}
detector.patterns.patterns_enabled: {choice: [abcdefgh, abcdefghij]}
