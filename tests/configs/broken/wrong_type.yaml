seed: hello
