"""lesample: LESAMPLE (Adu-Bredu, Zeng, Pusalkar and Jenkins, RA-L 2021), task planning for
low-entropy belief states, with Fast Downward, over files."""

__version__ = "0.1.0"
