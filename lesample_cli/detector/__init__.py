"""Perception from pixels: the head camera, a small torch classifier, and the geometry that
turns an RGB-D frame with instance masks into Detections.

Modules: ``camera`` (render and store frames; pybullet is imported only to render),
``frame`` (the RGB-D frame file: PNG plus an ``.npz`` sidecar), ``net`` (the CNN and its
weights), ``crops`` (instance crops and their metric features), ``geometry`` (3D positions and
supports from depth), ``data`` and ``train`` (the project's own training set and training),
``model`` (the ImageDetector that composes them).
"""
