"""The rong2009 fitness (Rong et al. 2009, §4.2: "the objective function ... is simply the forward
speed"): forward speed of a fixed-length walk in cm/s, a fall scoring 0
(:func:`mjxgait.fitness.forward_speed`)."""

from mjxgait.fitness import forward_speed as fitness

UNIT = "cm/s"
LABEL = "forward speed (cm/s)"

__all__ = ["LABEL", "UNIT", "fitness"]
