"""The paper's running example (section III-B) as an action chain: approachBall then dribbleBall.

    1: approachBall( 1:x=0, 2:y=1, 3:phi=0, 4:v=0,  11:xg=3, 12:yg=1, 13:phig=[-pi,pi], 14:vg=[0,0.3] )
    2: dribbleBall( 11:x=3, 12:y=1, 13:phi=[-pi,pi], 14:v=[0,0.3],  21:xg=1, 22:yg=3, 23:phig=2.6, 24:vg=0 )
"""

from __future__ import annotations

import math

from subgoal.core.chain import ActionChain
from subgoal.core.tables import ModelTable


def soccer_example_chain(approach: ModelTable | None, dribble: ModelTable | None,
                         start: tuple[float, float, float, float] = (0.0, 1.0, 0.0, 0.0),
                         ball: tuple[float, float] = (3.0, 1.0),
                         goal: tuple[float, float, float] = (1.0, 3.0, 2.6)) -> ActionChain:
    chain = ActionChain(max_actions=2, max_ids=16)
    for i, v in zip((1, 2, 3, 4), start):
        chain.bind(i, v)
    chain.bind(11, ball[0])
    chain.bind(12, ball[1])
    chain.set_free(13, -math.pi, math.pi, angular=True)
    chain.set_free(14, 0.0, 0.3)
    for i, v in zip((21, 22, 23), goal):
        chain.bind(i, v)
    chain.bind(24, 0.0)
    chain.add("goto_pose", [1, 2, 3, 4, 11, 12, 13, 14], approach, label="approachBall")
    chain.add("dribble_ball", [11, 12, 13, 14, 21, 22, 23, 24], dribble, label="dribbleBall")
    return chain
