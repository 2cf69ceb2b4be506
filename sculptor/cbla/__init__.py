"""sculptor.cbla"""
