"""Implementations of the walk controller's behaviours (registered as the `walking` catalog)."""

IMPLEMENTATIONS: dict[str, str] = {
    "walking.leg": "behgraph.walking.legs:LegKinematics",
    "walking.foot_contact": "behgraph.walking.legs:FootContact",
    "walking.contact_filter": "behgraph.walking.legs:ContactFilter",
    "walking.inclination_filter": "behgraph.walking.legs:InclinationFilter",
    "walking.balance_fit": "behgraph.walking.balance:BalanceFit",
    "walking.balance_dof": "behgraph.walking.balance:BalanceDof",
    "walking.balance_legs": "behgraph.walking.balance:BalanceLegs",
    "walking.lag_watch": "behgraph.walking.balance:LagWatch",
    "walking.posture": "behgraph.walking.adaptation:Posture",
    "walking.ground_contact": "behgraph.walking.compliance:GroundContact",
    "walking.step_higher": "behgraph.walking.compliance:StepHigher",
    "walking.step": "behgraph.walking.walk:Step",
    "walking.lift_margin": "behgraph.walking.support:LiftMargin",
    "walking.drive": "behgraph.walking.drive:Drive",
    "walking.turn_centre": "behgraph.walking.heading:TurnCentre",
    "walking.odometry": "behgraph.walking.heading:Odometry",
    "walking.heading_hold": "behgraph.walking.heading:HeadingHold",
}
