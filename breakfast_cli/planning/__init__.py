"""Task planning: breakfast -> robot task plan (pure logic, no physics)."""
