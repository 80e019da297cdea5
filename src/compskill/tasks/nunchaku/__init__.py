"""The nunchaku flipping challenge: the 6-DOF arm with a haptic hand at 1 kHz (``env``), the
simulated mentor (``mentor``), the skill file ``nunchaku_flip.yaml`` (the paper's Fig. 5), the
task (``spec.NUNCHAKU``), the recipe the studies chose (``recipe``), the release plan's motion
primitive (``primitive``), the main job (``demo``) and its report (``report``). Importing this
package loads none of them.
"""
