"""sculptor.drivers"""
