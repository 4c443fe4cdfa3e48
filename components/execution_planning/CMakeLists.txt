# Execution planning (issue 7)
