runtime: 5
