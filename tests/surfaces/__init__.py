"""Tests of graspqp.surfaces."""
