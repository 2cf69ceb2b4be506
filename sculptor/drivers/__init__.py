"""Device drivers between a node's output and the actuator (thesis 4.5.2, appendix C).

Each kind exists as a vectorised bank (what the runtime steps at the I/O
rate) and as a scalar class that is a bank of one, so the maths exists once.
"""

from sculptor.drivers.average import Average, AverageBank
from sculptor.drivers.led import LedDriver, LedDriverBank
from sculptor.devices.drivers import LED_DRIVER, SMA_CONTROLLER
from sculptor.drivers.sma import SmaController, SmaControllerBank

WRITER_BANKS = {LED_DRIVER.name: LedDriverBank, SMA_CONTROLLER.name: SmaControllerBank}
"""The bank class of each driver kind a node writes through; each has ``from_graph(drivers, devices)``."""

__all__ = ["Average", "AverageBank", "LedDriver", "LedDriverBank", "SmaController", "SmaControllerBank",
           "WRITER_BANKS"]
