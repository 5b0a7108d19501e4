"""The Instance for an FMU: FMI 2.0 or 3.0 co-simulation, or FMI 2.0 model exchange wrapped as co-simulation."""

from .fmi import Instance, Instance3
from .model_exchange import ModelExchangeInstance


def open_instance(component, start_time, stop_time):
    """An Instance for the FMU's FMI version (2.0 or 3.0); a model-exchange-only FMI 2.0 FMU wrapped as
    co-simulation (model_exchange.py)."""
    md = component.model_description
    if str(md.fmiVersion).startswith("3"):
        return Instance3(component, start_time, stop_time)
    if md.coSimulation is None and md.modelExchange is not None:
        return ModelExchangeInstance(component, start_time, stop_time)
    return Instance(component, start_time, stop_time)
