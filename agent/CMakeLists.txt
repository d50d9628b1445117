# The DDS agent (issue 3).
