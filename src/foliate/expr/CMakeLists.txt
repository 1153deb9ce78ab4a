foliate_module(expr DEPS foliate::scene)
