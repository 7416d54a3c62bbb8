"""State estimation of both tails from their raw sensor frames (dissertation section 7.1)."""
