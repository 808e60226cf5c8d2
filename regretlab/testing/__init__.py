"""Testing helpers users can import: hypothesis strategies and seeded generators of random systems."""
