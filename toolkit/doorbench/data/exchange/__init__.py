"""Label exchange with the labelling tools teams already use: CVAT for images 1.1 XML
(:mod:`.cvat`) and Label Studio JSON (:mod:`.labelstudio`). Both are conversions of
:class:`doorbench.data.hand_labels.HandFrame` (image points and what the labeller said);
bearings are derived when the records are written, through the recording's camera."""
