# SMPL-X body model (issue 3)
