"""The rclpy nodes of the loop and the recorder (one process each, or composed)."""

from ..threads import single_threaded_blas

single_threaded_blas()   # before any node module imports numpy
