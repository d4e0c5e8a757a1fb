"""Route the core's stdlib logging into rospy's loggers (rospy wires only its own ``rosout`` logger)."""

from __future__ import annotations

import logging

import rospy

_LEVELS = (
    (logging.ERROR, rospy.logerr),
    (logging.WARNING, rospy.logwarn),
    (logging.INFO, rospy.loginfo),
    (logging.NOTSET, rospy.logdebug),
)


class RospyHandler(logging.Handler):
    """Forwards each record to the rospy function of its level, prefixed with the node name."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            message = f"{rospy.get_name()}: {record.getMessage()}"
            for level, function in _LEVELS:
                if record.levelno >= level:
                    function(message)
                    return
        except Exception:  # logging must never break the control loop
            self.handleError(record)


def route_core_logging(*, verbose: bool) -> None:
    """Install the handler on the ``overt_attention`` logger (INFO, or DEBUG when verbose)."""
    logger = logging.getLogger("overt_attention")
    if not any(isinstance(h, RospyHandler) for h in logger.handlers):
        logger.addHandler(RospyHandler())
    logger.setLevel(logging.DEBUG if verbose else logging.INFO)
    logger.propagate = False
