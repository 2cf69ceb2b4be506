"""sculptor.runtime"""
