foliate_module(control DEPS foliate::graph nlohmann_json::nlohmann_json)
