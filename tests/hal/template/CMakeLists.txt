# Tests of hal/template (label unit): the template is a valid port.
dr_add_test(NAME test_port_template SOURCES test_port_template.c LABELS unit
            LIBS dr_hal_template dr_app)
