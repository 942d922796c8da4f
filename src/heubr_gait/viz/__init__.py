"""Pictures: the paper's figures, plotting helpers and the offline meshcat page."""
