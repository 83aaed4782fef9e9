%YAML:1.0
---- cv-%YAML:1.0
---- cv  : 3
 
