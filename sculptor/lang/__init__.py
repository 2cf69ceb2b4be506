"""sculptor.lang"""
