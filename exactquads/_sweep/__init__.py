"""Private internals of :mod:`exactquads.sweep`, one concern per module.

- ``grid``: exact conversion of the input to a common integer grid;
- ``events``: the exact event queue (points ordered by x, then y);
- ``status``: the key class ordering segments along the sweep line;
- ``engine``: the Bentley–Ottmann loop itself.
"""
