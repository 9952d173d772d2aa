// Analysis benchmarks are added with the analysis library.
