"""All terminal output (rich) and figures live here; nothing here decides anything."""
