"""A new user's task on Gymnasium's own ``Pendulum-v1``: swing up from hanging, then balance."""
