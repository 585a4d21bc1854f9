# The papers as written: `doorbench eval --preset paper-literal`.
# Every reading at the papers' words; every gate the papers do not have turned off.
# Keys not given here keep doorbench's defaults (README, "Paper readings chosen", says
# which defaults are the papers' and which are doorbench's own).
detector:
  patterns:
    # Posada §2.3: "the patterns containing double lines are ... matched first"
    order: doubles_first
    # not in Posada: the door-width gate (0.5-2.0 m at an assumed 2.05 m door height), off
    door_width_m: [0.0, .inf]
    # not in Posada: at most 50 % overlap with an accepted door, off
    max_overlap: 1.0
    # not in Posada: posts at least 8 % of the image radius, off
    min_post_length: 0.0
ekf:
  # Posada §3.1, Fig. 4: triangulation from "two consecutive poses"
  baseline: consecutive
  # not in Posada: the 10 degree parallax gate on z_t, off (only exactly parallel rays refused)
  min_parallax_deg: 0.0
bayes:
  # Lee §2: the door frame is "less than about 50mm": 50 mm, no margin
  frame_width_margin_m: 0.0
  # Lee §4 localised with GVG-SLAM, not perfect poses: odometry (also the default)
  pose_source: odometry
