"""sculptor.backends"""
