"""Five-bar multi-model computed-torque controller: C library + Python binding.

The C library (controller/include/fivebar_controller.h) is built into
build/lib/libfivebar_controller.so; :mod:`controller.binding` wraps it with
ctypes, :mod:`controller.gains` designs the outer-loop gains.
"""
