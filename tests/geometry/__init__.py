"""Tests of graspqp.geometry."""
