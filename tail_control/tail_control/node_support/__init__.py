"""Shared ROS side of every node of the workspace: QoS profiles, parameters from the library's specs,
lifecycle bringup, ``/diagnostics`` messages, the collector's freeze for warm processes, and the run/shutdown
helper (see each module's doc).

A node built on it::

    class MyNode(LifecycleNode):
        def __init__(self):
            super().__init__("my_node")
            self.params = NodeParameters(self)
            self.params.declare_settings(LIFECYCLE_SETTINGS)
            self.params.declare_specs(USRT_CONTROL_SCHEMA, load_control_parameters()[1], live={"K0", "K1"})
            self.pub = self.create_publisher(ActuatorCommand, "/tail/actuator_command", qos.command(0.002))

    main = main_for(MyNode)
"""
from . import qos
from .diagnostics import diagnostic_array
from .heap import freeze_long_lived
from .lifecycle import BringupError, LifecycleClient, bring_down, bring_up, state_of
from .parameters import NodeParameters, Setting, defaults_of, si_unit, spec_descriptor
from .runner import (
    EXIT_ERROR,
    EXIT_OK,
    EXIT_PARAMETER,
    main_for,
    make_executor,
    request_stop,
    run,
    stop_spinning,
)

LIFECYCLE_SETTINGS = {
    "autostart": Setting(False, "configure and activate at start; else wait for <node>/change_state "
                                "(lifecycle_bringup, or 'ros2 lifecycle set' on a full install)"),
}

__all__ = [
    "EXIT_ERROR",
    "EXIT_OK",
    "EXIT_PARAMETER",
    "LIFECYCLE_SETTINGS",
    "BringupError",
    "LifecycleClient",
    "NodeParameters",
    "Setting",
    "bring_down",
    "bring_up",
    "defaults_of",
    "diagnostic_array",
    "freeze_long_lived",
    "main_for",
    "make_executor",
    "qos",
    "request_stop",
    "run",
    "si_unit",
    "spec_descriptor",
    "state_of",
    "stop_spinning",
]
