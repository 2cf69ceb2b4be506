"""sculptor.analysis"""
