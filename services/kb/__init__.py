"""The knowledge base service (world state, revisions, deltas) and its client-side mirror."""
