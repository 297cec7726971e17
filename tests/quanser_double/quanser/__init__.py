"""Test double of Quanser's Python API (see ../README.md): only ``hardware``."""
