# The OSA controller as an out-of-tree controller of the Crazyflie firmware
# (layout of the firmware's examples/app_out_of_tree_controller).
#   make CRAZYFLIE_BASE=/path/to/crazyflie-firmware        builds cf2.bin with OSA
#   make CRAZYFLIE_BASE=... cload                           flashes it over the radio
# docs/crazyflie.md says how, and what the controller expects.
CRAZYFLIE_BASE ?= ../../../crazyflie-firmware

# The controller core's headers (core/include, two levels up) and this app's own.
EXTRA_CFLAGS += -I$(PWD)/../../core/include -I$(PWD)/src -DOSA_SINGLE

# CONFIG_CONTROLLER_OOT=y is all the firmware needs: no app task.
OOT_CONFIG := $(PWD)/app-config

include $(CRAZYFLIE_BASE)/tools/make/oot.mk
