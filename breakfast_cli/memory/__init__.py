"""Long-term episodic memory and the k-day short-term memory."""
