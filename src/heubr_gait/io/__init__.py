"""Outside input and outputs: validation and bounds, atomic files and the output folder, reports, JSON."""
