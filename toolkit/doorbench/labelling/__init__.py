"""Labelling a recording in the browser (``doorbench label``): a local web app that offers
the detector's doors and the last labelled frame's, lets a person accept, adjust, reject or
draw them, and saves every change at once into a JSON Lines label file."""
