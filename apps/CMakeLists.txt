# One thin main per tool (added as their issues land).
