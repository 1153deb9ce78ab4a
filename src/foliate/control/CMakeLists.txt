foliate_module(control DEPS foliate::core)
