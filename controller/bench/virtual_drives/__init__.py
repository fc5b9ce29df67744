"""Virtual CiA 402 drives for the bench runtime's tests.

Two drives (python `canopen` LocalNode, an implementation independent of the
bench's C master) on a python-can bus that carries CAN frames over UDP on
127.0.0.1 (:class:`UdpCanBus`), moving the plant FMU (fmpy) with the torques
the master commands. Run with ``python -m controller.bench.virtual_drives``.
"""
from .udp_bus import UdpCanBus  # noqa: F401
