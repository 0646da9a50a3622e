"""The arrested-landing components built from the FEM core's elements: arresting gear (pendant,
purchase cables, dampers, engine), landing gears (strut, unsprung mass, tire) and the arresting hook.
Each `add_*` function adds its part to a ModelBuilder from a parameter mapping (the TOML sections)."""
