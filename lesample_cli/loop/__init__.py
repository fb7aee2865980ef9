"""The episode loop (Algorithm 1) and the interfaces it runs against: the world an executor acts
in (``world``), the detectors that perceive it (``perception``), executing and validating a
plan (``execution``), the task planner the methods call (``planning``), and building an
episode from a configuration (``runner``)."""
