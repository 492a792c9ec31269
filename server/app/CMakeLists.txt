# executables
