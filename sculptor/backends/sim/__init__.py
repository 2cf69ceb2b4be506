"""sculptor.backends.sim"""
