"""Creating new breakfast options (paper, "Creating New Breakfast Options").
May import memory, body, port, house, base; pure numpy, never world, robot or above.

Public API (pure numpy; no pybullet, cv2 or scipy):

    surprise(memory_item_tuples, catalog, seed=None, count=1, jitter=DEFAULT_JITTER) -> list[Surprise]
        Surprise: .items .sampled .added (Addition: .item .for_ .rule) .attempts .to_json()
    learn_rules(memory, catalog) -> KnowledgeGraph   (.rules[food].utensils/.foods, .to_json(), .is_valid(items))
    Repairer(graph).repair(items) -> (items, [Addition, ...])
    Creator(memory, catalog, jitter).run(n, rng) -> Batch (.counts() for the paper's experiment)
"""

from breakfast_cli.creativity.create import Creator, Surprise, surprise
from breakfast_cli.creativity.repair import Addition, Repairer
from breakfast_cli.creativity.rules import FoodRule, KnowledgeGraph, learn_rules
from breakfast_cli.creativity.sampler import DEFAULT_JITTER, GaussianSampler

__all__ = [
    "Addition",
    "Creator",
    "DEFAULT_JITTER",
    "FoodRule",
    "GaussianSampler",
    "KnowledgeGraph",
    "Repairer",
    "Surprise",
    "learn_rules",
    "surprise",
]
