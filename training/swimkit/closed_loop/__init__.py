"""Closed-loop training of distilled controllers (DAgger, Ross et al. 2011), after the evaluation stage.

Takes a finished ``distil-dd`` or ``distil-mm`` run and its motion dataset; rolls the controller out in the
runtime under a game's commands (``swimkit.evaluate.scenes``, ``swimkit.evaluate.rollout``), labels the
states it visits from the dataset (``labels``), and fine-tunes it on the recorded windows and the visited
ones together (``dagger`` for DD, ``mm_dagger`` for motion matching, its phases and trajectories; the
run folder and checkpoints both share: ``run``); hands on a run folder that ``swimkit publish-dd`` or
``swimkit publish-mm`` publishes through the evaluation gates.
"""
