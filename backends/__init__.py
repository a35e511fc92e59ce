"""Device backends implementing handio interfaces, one subpackage per device family."""
