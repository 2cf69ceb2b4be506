"""sculptor.record"""
