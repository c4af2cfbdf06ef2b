"""The firmware side of cfql: the Arduino library, its sketches, and processor in the loop.

- :mod:`cfql.mcu.library` assembles the Arduino library (1.5 format) and its installable ZIP
  from ``core/`` (``make arduino``).
- :mod:`cfql.mcu.arduino` compiles a sketch with the Arduino IDE's build engine
  (``arduino-builder``) and reports its flash and RAM.
- :mod:`cfql.mcu.pil` runs the Navigation sketch, compiled for an ATmega328P or an ATtiny85, in
  libsimavr, closed loop with the simulator (``cfql navigate --mcu``).
"""
