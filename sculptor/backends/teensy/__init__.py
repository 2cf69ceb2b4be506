"""sculptor.backends.teensy"""
