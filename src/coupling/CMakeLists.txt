# Solid contact (penalty, Coulomb friction) and the water–structure penalty coupling (DESIGN.md §2.4).
# Dependencies point one way: euler, lagrange <- coupling <- app.
add_library(rb_coupling STATIC broad_phase.cpp contact.cpp contact_checkpoint.cpp fsi.cpp terrain_solid.cpp)
target_link_libraries(rb_coupling PUBLIC rb_euler rb_lagrange PRIVATE rb_warnings)
