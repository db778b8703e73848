"""Scene core: frozen scene descriptions, engine assembly, reporters and run control."""
