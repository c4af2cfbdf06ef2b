"""cfql: learning robot navigation on tiny computers.

Q-learning, Fuzzy Q-learning and integer-only Compact Fuzzy Q-learning
(Wicaksono et al., *Compact Fuzzy Q Learning for Autonomous Mobile Robot
Navigation*) inside a C99 subsumption controller, driven from a fast,
Webots-faithful 2D simulator.
"""

__version__ = "0.1.0"
