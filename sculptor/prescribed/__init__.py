"""sculptor.prescribed"""
