#!/usr/bin/python3
"""A FAKE participant that never connects: it takes the participants' command line and sleeps.

Used as structure.command by check_coupled.py `silent`, to check that the coupler gives up
after coupling.timeout with a clear error and stops everything.
"""
import time

time.sleep(600)
