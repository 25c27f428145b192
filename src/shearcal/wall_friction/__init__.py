"""The wall-friction study on the FT4 cell (issue 13; paper appendix A.2, Table 8, Fig. 13)."""
