"""Safety limits shared by the compiler, the simulator and the boards.

``ceilings`` holds the board's own SMA ceilings (the one home of those
numbers; firmware/core/ceilings.h is generated from it) and ``limiter`` the
board's SMA limiter in numpy, proven identical to firmware/core/sma_limiter.cpp
on shared replays (tests/firmware/test_limiter_twin.py).
"""
