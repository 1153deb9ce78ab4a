foliate_module(graph DEPS foliate::expr)
