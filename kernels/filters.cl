// SPEC 3-6 (and R5-R7): the bilateral filters with jet predictors, one gather kernel per
// stage over the neighbour table, double-buffered.
