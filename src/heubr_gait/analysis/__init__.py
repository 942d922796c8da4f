"""The paper's analysis: cases, the comparison of section IV and its claims."""
