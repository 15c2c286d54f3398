# Penalty contact and water–structure coupling arrive with their issues; the target exists so
# that the dependency direction (euler, lagrange <- coupling <- app) is fixed from the start.
add_library(rb_coupling INTERFACE)
target_link_libraries(rb_coupling INTERFACE rb_euler rb_lagrange)
