"""A robot placed on a terrain: the placement (inverse kinematics of the base and legs onto the
terrain or onto footholds), footholds, the legs' batched kinematics, and the contact set of the
support feet."""

from legforce.core.lazy import lazy_exports

#: public name -> the module that defines it (loaded on first use)
EXPORTS = {
    "FootPlacement": "legforce.stance.placement",
    "Placement": "legforce.stance.placement",
    "place": "legforce.stance.placement",
    "place_feet": "legforce.stance.placement",
    "place_on_footholds": "legforce.stance.placement",
    "place_on_terrain": "legforce.stance.placement",
    "support_feet": "legforce.stance.placement",
    "lift_swing_feet": "legforce.stance.placement",
    "ContactSet": "legforce.stance.contacts",
    "contact_set": "legforce.stance.contacts",
    "equilibrium_matrix": "legforce.stance.contacts",
    "ball_foothold": "legforce.stance.footholds",
    "LegChains": "legforce.stance.chains",
    "LegPoses": "legforce.stance.chains",
    "leg_chains": "legforce.stance.chains",
}
__all__ = sorted(EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, EXPORTS)
