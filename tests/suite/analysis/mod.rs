mod achievable;
